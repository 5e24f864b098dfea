//! `#[derive(Vertex)]` for Lanterna; see [`macro@Vertex`].

use proc_macro::TokenStream;
use quote::quote;
use syn::{parse_macro_input, Data, DeriveInput, Fields, LitInt};

/// Derives `lanterna::vertex::Vertex` for a `#[repr(C)]` struct with named
/// fields: each field's name, real offset (`core::mem::offset_of!`),
/// component type, component count and column count, from the field type's
/// `lanterna::vertex::VertexAttribute` implementation (`f32`, `[f32; N]`,
/// glam vectors and matrices, `i32`/`u32` arrays, 8- and 16-bit integer
/// arrays, `half::f16` arrays).
///
/// **How fields meet shader inputs.** A field feeds the vertex shader input
/// whose name is the field's name, compared ignoring case and underscores,
/// after dropping one leading `in`, `in_`, `a_` or `v_` from the input's
/// name: `position` feeds `inPosition`, `in_position`, `aPosition` or
/// `position`; `tex_coord` feeds `inTexCoord`. `#[vertex(location = N)]`
/// binds a field to location `N` instead (for inputs without names, or
/// names that do not match). An input no field feeds is an error naming
/// the input and the vertex types searched.
///
/// **Formats.** A field is fetched in its own format: `[f32; 3]` as
/// `R32G32B32_SFLOAT`, `[half::f16; 2]` as `R16G16_SFLOAT` (read by a
/// `vec2`), `[u8; 4]` as `R8G8B8A8_UINT` (read by a `uvec4`).
/// `#[vertex(normalized)]` on an 8- or 16-bit integer field fetches it
/// `UNORM` / `SNORM`, read by a float input in [0, 1] / [-1, 1]: a
/// `[u8; 4]` color in 4 bytes instead of 16. Each field is checked against
/// its input (float against int, bits, component and column counts).
///
/// ```ignore
/// #[derive(Clone, Copy, lanterna::vertex::Vertex)]
/// #[repr(C)]
/// struct Vertex {
///     position: [f32; 3],            // in vec3 inPosition
///     #[vertex(normalized)]
///     color: [u8; 4],                // in vec4 inColor
///     uv: [lanterna::half::f16; 2],  // in vec2 inUV
///     #[vertex(location = 3)]
///     id: u32,                       // layout(location = 3) in uint
/// }
/// ```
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
        let mut normalized = false;
        for attr in field.attrs.iter().filter(|a| a.path().is_ident("vertex")) {
            attr.parse_nested_meta(|m| {
                if m.path.is_ident("location") {
                    let n: LitInt = m.value()?.parse()?;
                    let n: u32 = n.base10_parse()?;
                    location = quote!(::core::option::Option::Some(#n));
                    Ok(())
                } else if m.path.is_ident("normalized") {
                    normalized = true;
                    Ok(())
                } else {
                    Err(m.error("expected `location = N` or `normalized`"))
                }
            })?;
        }
        let field_name = ident.to_string();
        let constructor = if normalized {
            quote!(normalized)
        } else {
            quote!(of)
        };
        records.push(quote! {
            ::lanterna::vertex::VertexField::#constructor::<#ty>(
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
