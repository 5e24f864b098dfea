//! `#[derive(Vertex)]` for Lanterna.
//!
//! On a `#[repr(C)]` struct with named fields, it implements
//! `lanterna::vertex::Vertex`: each field's name, real offset
//! (`core::mem::offset_of!`), component type, component count and column
//! count, from the field type's `lanterna::vertex::VertexAttribute`
//! implementation. `#[vertex(location = N)]` on a field binds it to shader
//! location N instead of matching by name.

use proc_macro::TokenStream;
use quote::quote;
use syn::{parse_macro_input, Data, DeriveInput, Fields, LitInt};

/// Derives `lanterna::vertex::Vertex`. See the crate documentation.
#[proc_macro_derive(Vertex, attributes(vertex))]
pub fn derive_vertex(input: TokenStream) -> TokenStream {
    let input = parse_macro_input!(input as DeriveInput);
    match expand(&input) {
        Ok(tokens) => tokens.into(),
        Err(e) => e.to_compile_error().into(),
    }
}

fn expand(input: &DeriveInput) -> syn::Result<proc_macro2::TokenStream> {
    let name = &input.ident;
    let repr_c = input.attrs.iter().any(|a| {
        a.path().is_ident("repr")
            && a.parse_nested_meta(|m| {
                if m.path.is_ident("C") {
                    Ok(())
                } else {
                    Err(m.error("not C"))
                }
            })
            .is_ok()
    });
    if !repr_c {
        return Err(syn::Error::new_spanned(
            name,
            "#[derive(Vertex)] needs #[repr(C)]: the GPU reads the fields at fixed offsets",
        ));
    }
    let Data::Struct(data) = &input.data else {
        return Err(syn::Error::new_spanned(
            name,
            "#[derive(Vertex)] works on structs only",
        ));
    };
    let Fields::Named(fields) = &data.fields else {
        return Err(syn::Error::new_spanned(
            name,
            "#[derive(Vertex)] needs named fields (they match shader inputs by name)",
        ));
    };
    let (impl_generics, ty_generics, where_clause) = input.generics.split_for_impl();
    let mut records = Vec::new();
    for field in &fields.named {
        let ident = field.ident.as_ref().expect("named field");
        let ty = &field.ty;
        let mut location = quote!(::core::option::Option::None);
        for attr in field.attrs.iter().filter(|a| a.path().is_ident("vertex")) {
            attr.parse_nested_meta(|m| {
                if m.path.is_ident("location") {
                    let n: LitInt = m.value()?.parse()?;
                    let n: u32 = n.base10_parse()?;
                    location = quote!(::core::option::Option::Some(#n));
                    Ok(())
                } else {
                    Err(m.error("expected `location = N`"))
                }
            })?;
        }
        let field_name = ident.to_string();
        records.push(quote! {
            ::lanterna::vertex::VertexField::of::<#ty>(
                #field_name,
                #location,
                ::core::mem::offset_of!(#name #ty_generics, #ident),
            )
        });
    }
    Ok(quote! {
        // SAFETY: every listed field is a field of this #[repr(C)] struct at
        // its offset_of! offset, and its type implements VertexAttribute.
        unsafe impl #impl_generics ::lanterna::vertex::Vertex for #name #ty_generics #where_clause {
            fn fields() -> ::std::vec::Vec<::lanterna::vertex::VertexField> {
                ::std::vec![#(#records),*]
            }
        }
    })
}
